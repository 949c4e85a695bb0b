# expect: two_fields_wrong.yaml:10: cybercars[0].depart_s: Input should be greater than or equal to 0 (got -3) (also wrong: cybercars[0].cruise_speed_mps, cybercars[0].vehicle.wheelbase_m)
name: corpus
network: ../../networks/tiny/tiny.net.xml
poles: ../../networks/tiny/poles.geojson
duration_s: 60
demand: {pedestrians_per_hour: 100}
cybercars:
  - id: cc0
    route: {edges: [w2c, c2e, e2x]}
    depart_s: -3
    cruise_speed_mps: fast
    vehicle: {wheelbase_m: 0}
