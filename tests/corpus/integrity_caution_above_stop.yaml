# expect: caution_position_std_m must be below stop_position_std_m
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
    localisation: {integrity: {caution_position_std_m: 0.5, stop_position_std_m: 0.3}}
