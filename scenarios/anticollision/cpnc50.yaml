# Euro NCAP-style pedestrian test (CPNC50): Child walking at 5 km/h from behind two cars parked on the near side, struck at 50 %.
# The cybercar drives a straight road at its cruise speed; the pedestrian waits at the kerb
# and starts on a course that meets the cybercar if neither reacts. Sweep the speed and the
# anticollision switch:
#   cosim sweep scenarios/anticollision/cpnc50.yaml --seeds 1-3 \
#     --set cybercars.0.cruise_speed_mps=2,3,4,5,6 --set cybercars.0.anticollision.enabled=true,false \
#     --out runs/cpnc50
name: cpnc50
network: ../../networks/straight/straight.net.xml
poles: ../../networks/straight/poles.geojson
duration_s: 90
seed: 1
cybercars:
  - id: cc0
    route: {edges: [road]}
    cruise_speed_mps: 4.0
    vehicle: {max_speed_mps: 6.5}
events:
  - type: pedestrian_crossing
    cybercar: cc0
    at_path_distance_m: 150
    side: near
    speed_mps: 1.39
    overlap: 0.5
    pedestrian: child
    # starts just behind the parked cars, timed to meet the cybercar (time to arrival = walk / speed)
    occluded_by_parked: true
