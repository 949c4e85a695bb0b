"""The class of a collision, from the facts its event records: every class from made-up
contacts, the order the rules are tried in, and the events of older runs."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import pytest

from cosim.metrics.collisions import COLLISION_CLASSES, class_counts, classify
from cosim.results.summary import CollisionClasses, metric_info


def contact(**fields: Any) -> dict[str, Any]:
    """A collision event: a pedestrian walking at 1.3 m/s into the side of a cybercar
    driving at 2 m/s on a shared lane, not jammed; `fields` change it."""
    return {"t": 12.0, "type": "collision", "cybercar": "cc", "other": "p", "kind": "pedestrian",
            "cybercar_speed_mps": 2.0, "other_speed_mps": 1.3, "cybercar_closing_mps": 0.0,
            "x": 0.0, "y": 0.0, "lane": "zone_0", "lane_type": "shared_lane", "jammed": False,
            "other_stood_s": 0.0, **fields}


@pytest.mark.parametrize(("fields", "expected"), [
    # driving into it at 1.5 m/s (its closing speed): at fault, whoever and wherever
    ({"cybercar_closing_mps": 1.5}, "cybercar_at_fault"),
    ({"cybercar_closing_mps": 0.11, "jammed": True, "lane_type": "crossing"},
     "cybercar_at_fault"),
    ({"kind": "passenger", "cybercar_closing_mps": 0.5, "jammed": None},
     "cybercar_at_fault"),
    # a car rear-ending it, or into its side while it stands
    ({"kind": "passenger", "cybercar_closing_mps": -2.0, "jammed": None,
      "lane_type": "lane"}, "vehicle_into_cybercar"),
    ({"kind": "bicycle", "cybercar_speed_mps": 0.0, "jammed": None},
     "vehicle_into_cybercar"),
    # a jammed pedestrian squeezing into it, on any lane (also on a crossing)
    ({"jammed": True, "other_speed_mps": 0.3, "cybercar_speed_mps": 0.0},
     "jammed_pedestrian"),
    ({"jammed": True, "lane_type": "crossing"}, "jammed_pedestrian"),
    # walking into it on a zebra, standing or moving
    ({"lane_type": "crossing", "cybercar_speed_mps": 0.0}, "on_crossing"),
    ({"lane_type": "crossing"}, "on_crossing"),
    # walking into it standing (below 0.1 m/s), on a shared lane or a walking area
    ({"cybercar_speed_mps": 0.0}, "pedestrian_into_standing"),
    ({"cybercar_speed_mps": 0.09, "cybercar_closing_mps": 0.09,
      "lane_type": "walking_area"}, "pedestrian_into_standing"),
    # walking into it moving, or it backing away: not at fault
    ({}, "pedestrian_into_moving"),
    ({"cybercar_speed_mps": 0.1, "cybercar_closing_mps": 0.1}, "pedestrian_into_moving"),
    ({"cybercar_closing_mps": -0.5, "lane_type": "sidewalk"}, "pedestrian_into_moving"),
])
def test_each_class_from_a_made_up_contact(fields: dict[str, Any], expected: str) -> None:
    assert classify(contact(**fields)) == expected


def test_an_event_of_an_older_run_is_classified_by_what_it_has() -> None:
    # no lane type nor jam flag; before closing speeds, the cybercar's own speed decides
    assert classify({"kind": "pedestrian", "cybercar_speed_mps": 1.2}) == "cybercar_at_fault"
    assert classify({"kind": "pedestrian", "cybercar_speed_mps": 0.0}) == \
        "pedestrian_into_standing"
    assert classify({"kind": "pedestrian", "cybercar_speed_mps": 1.2,
                     "cybercar_closing_mps": 0.0}) == "pedestrian_into_moving"
    assert classify({"kind": "passenger", "cybercar_speed_mps": 0.0}) == \
        "vehicle_into_cybercar"


def test_counts_have_every_class_in_order() -> None:
    events = [contact(cybercar_closing_mps=1.0), contact(jammed=True), contact(jammed=True),
              contact(cybercar_speed_mps=0.0), contact(kind="passenger", jammed=None)]
    counts = class_counts(events)
    assert tuple(counts) == COLLISION_CLASSES
    assert counts == {"cybercar_at_fault": 1, "vehicle_into_cybercar": 1,
                      "jammed_pedestrian": 2, "on_crossing": 0,
                      "pedestrian_into_standing": 1, "pedestrian_into_moving": 0}
    assert sum(counts.values()) == len(events)
    assert class_counts([]) == dict.fromkeys(COLLISION_CLASSES, 0)


def test_the_summary_has_a_count_per_class_summed_over_cybercars() -> None:
    assert tuple(f.name for f in fields(CollisionClasses)) == COLLISION_CLASSES
    for name in COLLISION_CLASSES:
        info = metric_info(f"safety.collisions_by_class.{name}")
        assert info is not None and (info.unit, info.over) == ("count", "sum")
    assert metric_info("safety.collisions_by_class.nothing") is None
