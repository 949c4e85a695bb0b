# Euro NCAP-style pedestrian test (CPFA50): Adult running at 8 km/h from the far side (the left), struck at 50 % of the width.
# The cybercar drives a straight road at its cruise speed; the pedestrian waits at the kerb
# and starts on a course that meets the cybercar if neither reacts. Sweep the speed and the
# anticollision switch:
#   cosim sweep scenarios/anticollision/cpfa50.yaml --seeds 1-3 \
#     --set cybercars.0.cruise_speed_mps=2,3,4,5,6 --set cybercars.0.anticollision.enabled=true,false \
#     --out runs/cpfa50
name: cpfa50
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
    side: far
    speed_mps: 2.22
    overlap: 0.5
    pedestrian: adult
    trigger: {time_to_arrival_s: 4.0}
    occluded_by_parked: false
