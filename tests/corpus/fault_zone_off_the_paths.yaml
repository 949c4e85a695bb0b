# expect: faults[0].zone: the zone at (2500, 900) of radius 40 m does not reach any cybercar's path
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
faults:
  - {type: encoder_slip, slip: 0.1, zone: {x_m: 2500, y_m: 900, radius_m: 40}}
