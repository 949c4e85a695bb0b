# Euro NCAP-style pedestrian test (CPLA): an adult walking at 5 km/h along the cybercar's lane,
# in its direction of travel, 25 % of the cybercar's width from the lane centre. The cybercar
# comes up behind and must slow to walking pace (or stop) instead of striking the walker.
#   cosim sweep scenarios/anticollision/cpla.yaml --seeds 1-3 \
#     --set cybercars.0.cruise_speed_mps=2,3,4,5,6 --set cybercars.0.anticollision.enabled=true,false \
#     --out runs/cpla
name: cpla
network: ../../networks/straight/straight.net.xml
poles: ../../networks/straight/poles.geojson
duration_s: 150
seed: 1
cybercars:
  - id: cc0
    route: {edges: [road]}
    cruise_speed_mps: 4.0
    vehicle: {max_speed_mps: 6.5}
events:
  - type: pedestrian_along_path
    cybercar: cc0
    at_path_distance_m: 60
    speed_mps: 1.39
    lateral_offset_m: 0.3
    direction: same
    trigger: {time_s: 0}
