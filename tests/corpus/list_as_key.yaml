# expect: a key must be a plain value
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
? [a, b]
: 1
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
    depart_s: 2
