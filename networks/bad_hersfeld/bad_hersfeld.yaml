# A starter scenario for bad_hersfeld, written by `cosim network import-osm`: one cybercar
# across the network among some traffic. Run it with: cosim run bad_hersfeld.yaml
name: bad_hersfeld
network: bad_hersfeld.net.xml
poles: poles.geojson
duration_s: 720
seed: 1
demand:
  pedestrians_per_hour: 600
  vehicles_per_hour: 200
  bicycles_per_hour: 30
cybercars:
  - id: cc0
    route: {from_edge: "541887709#1", to_edge: "104852905#5"}
    depart_s: 10
    cruise_speed_mps: 4
    localisation: {mode: ekf}
    anticollision: {enabled: true}
