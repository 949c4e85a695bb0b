# expect: faults[0].fraction: Input should be less than or equal to 1
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
faults:
  - {type: reflective_jackets, fraction: 1.5}
