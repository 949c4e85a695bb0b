# expect: its DOCTYPE declares XML entities, which SUMO does not read
name: corpus
network: data/entities.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
