# expect: :12: faults[0].zone.x_m: Input should be a finite number
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
faults:
  - {type: encoder_slip, slip: 0.1, zone: {x_m: .nan, y_m: 10, radius_m: 40}}
