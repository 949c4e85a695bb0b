# expect: cybercars[0].localisation.mode: 'cc0' localises with 'ekf', which matches poles, but the pole layout
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: data/empty_layout.geojson
duration_s: 60
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
