# expect: demand.route_files: SUMO refuses the route files: The vehicle type 'no_such_type' for vehicle 'v1' is not known.
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
seed: 1
demand: {route_files: [data/unknown_type.rou.xml]}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
