# expect: features[1]: x_net/y_net
name: corpus
network: ../../networks/old_town/old_town.net.xml
poles: data/poles_x_net_off.geojson
duration_s: 60
seed: 1
cybercars:
  - id: cc0
    route: {from_edge: bd_Chasles_2, to_edge: bd_de_la_Courtille_3}
    depart_s: 2
