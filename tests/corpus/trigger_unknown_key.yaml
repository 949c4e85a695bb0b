# expect: trigger_unknown_key.yaml:15: events[0].trigger.time_to_arival_s: unknown key (did you mean 'time_to_arrival_s'?); expected one of: time_s, time_to_arrival_s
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
    trigger:
      time_to_arival_s: 3
