# expect: c2d
name: corpus
network: data/islands.net.xml
duration_s: 60
cybercars:
  - id: cc0
    route: {from_edge: a2b, to_edge: c2d}
    localisation: {mode: ground_truth}
