# expect: :12: events[0].trigger.time_s: Input should be a finite number
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
events:
  - {type: pedestrian_crossing, cybercar: cc0, at_path_distance_m: 50, side: near, overlap: 0.5, trigger: {time_s: .inf}}
