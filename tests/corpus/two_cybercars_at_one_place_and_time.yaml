# expect: :14: cybercars[1].depart_s: 'cc1' departs 0.0 m from 'cc0', at the same time (2 s)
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
  - id: cc1
    route: {edges: [w2c, c2e, e2x]}
    depart_s: 2
