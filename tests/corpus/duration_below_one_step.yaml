# expect: :5: duration_s: 0.01 s is shorter than one SUMO step (step_length_s 0.1 s)
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 0.01
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
