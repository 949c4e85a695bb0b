# expect: needs the scenario's poles
name: corpus
network: ../../networks/tiny/tiny.net.xml
duration_s: 60
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
    depart_s: 2
    localisation: {mode: gps_odometry}
faults:
  - {type: poles_missing, fraction: 0.2}
