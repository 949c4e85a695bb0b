# expect: :11: cybercars[0].depart_s: 'cc0' departs at 59.95 s, after the last step of the run has begun (59.9 s; duration_s 60 s): it would never drive
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
    depart_s: 59.95
