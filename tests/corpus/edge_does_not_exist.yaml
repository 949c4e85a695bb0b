# expect: edge_does_not_exist.yaml:10: cybercars[0].route.edges[1]: edge 'nowhere' does not exist in tiny.net.xml
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, nowhere]}
    depart_s: 2
