# expect: allee_Marceau_NO
name: corpus
network: ../../networks/old_town/old_town.net.xml
duration_s: 60
cybercars:
  - id: cc0
    route: {edges: [allee_Marceau_NO]}
    localisation: {mode: ground_truth}
