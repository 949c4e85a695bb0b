# expect: does not reach the path of cybercar 'cc1'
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
    route: {edges: [n2p, p2q, q2r, r2n], loop: true}
faults:
  - {type: gps_outage, cybercar: cc1, zone: {x_m: 0, y_m: 0, radius_m: 5}}
