# expect: data/disconnected.rou.xml: a route goes from edge 'w2c' to 'e2x', which are not connected
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
demand: {route_files: [data/disconnected.rou.xml]}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
