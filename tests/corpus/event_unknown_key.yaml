# expect: event_unknown_key.yaml:14: events[0].overlaps: unknown key (did you mean 'overlap'?); expected one of: at_path_distance_m, cybercar, id, occluded_by_parked, overlap, pedestrian, side, speed_mps, start_distance_m, trigger, type
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
events:
  - type: pedestrian_crossing
    cybercar: cc0
    at_path_distance_m: 40
    overlaps: 0.5
