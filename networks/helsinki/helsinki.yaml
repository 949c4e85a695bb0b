# A starter scenario for helsinki, written by `cosim network import-osm`: one cybercar
# across the network among some traffic. Run it with: cosim run helsinki.yaml
name: helsinki
network: helsinki.net.xml
poles: poles.geojson
duration_s: 420
seed: 1
demand:
  pedestrians_per_hour: 600
  vehicles_per_hour: 200
  bicycles_per_hour: 30
cybercars:
  - id: cc0
    route: {from_edge: "-427775608#0", to_edge: "199025031"}
    depart_s: 10
    cruise_speed_mps: 4
    localisation: {mode: ekf}
    anticollision: {enabled: true}
