# A starter scenario for kotka, written by `cosim network import-osm`: one cybercar
# across the network among some traffic. Run it with: cosim run kotka.yaml
name: kotka
network: kotka.net.xml
poles: poles.geojson
duration_s: 720
seed: 1
demand:
  pedestrians_per_hour: 600
  vehicles_per_hour: 200
  bicycles_per_hour: 30
cybercars:
  - id: cc0
    route: {from_edge: "5184590#0", to_edge: "60273406#2"}
    depart_s: 10
    cruise_speed_mps: 4
    localisation: {mode: ekf}
    anticollision: {enabled: true}
