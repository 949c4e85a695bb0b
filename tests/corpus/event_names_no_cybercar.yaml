# expect: event_names_no_cybercar.yaml:13: events[0].cybercar: no cybercar 'cc9' (cybercars: cc0)
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
    depart_s: 2
events:
  - {type: stopped_vehicle, cybercar: cc9, at_path_distance_m: 40}
