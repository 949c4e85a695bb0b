# Rush hour in the old town: the evening peak, with more than a thousand pedestrians and
# three hundred cars and bicycles in the network at once, and ten cybercars crossing the
# centre and the pedestrian zone round the cathedral, with pole-matching localisation (ekf)
# and anticollision. The traffic builds up over the first minutes; the cybercars set off
# once it is there. The performance benchmarks run this scenario (benchmarks/overhead.py).
name: rush_hour
network: ../networks/old_town/old_town.net.xml
poles: ../networks/old_town/poles.geojson
duration_s: 1200
seed: 1
demand:
  pedestrians_per_hour: 7000
  vehicles_per_hour: 4000
  bicycles_per_hour: 600
cybercars:
  - id: cc0   # west to east through the cloister
    route: {from_edge: bd_Chasles_2, to_edge: bd_de_la_Courtille_3}
    depart_s: 300
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc1   # south to north through the cloister
    route: {from_edge: rue_Noel_Ballay_2, to_edge: bd_Maurice_Viollette_2_r}
    depart_s: 305
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc2   # east to west through the cloister
    route: {from_edge: bd_de_la_Courtille_3_r, to_edge: bd_Chasles_2_r}
    depart_s: 310
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc3   # north to south through the cloister
    route: {from_edge: bd_Maurice_Viollette_2, to_edge: rue_Noel_Ballay_2_r}
    depart_s: 315
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc4   # through the lights of rue Noel Ballay / rue Delacroix
    route: {from_edge: rue_Noel_Ballay_1, to_edge: rue_du_Bois_Merrain_2_r}
    depart_s: 320
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc5
    route: {from_edge: bd_Charles_Peguy, to_edge: bd_de_la_Courtille_1}
    depart_s: 325
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc6
    route: {from_edge: bd_de_la_Resistance, to_edge: bd_Maurice_Viollette_3_r}
    depart_s: 330
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc7
    route: {from_edge: bd_Clemenceau, to_edge: bd_Chasles_4_r}
    depart_s: 335
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc8
    route: {from_edge: bd_Maurice_Viollette_1, to_edge: bd_Charles_Peguy_r}
    depart_s: 340
    localisation: {mode: ekf}
    anticollision: {enabled: true}
  - id: cc9
    route: {from_edge: bd_de_la_Courtille_1_r, to_edge: bd_Chasles_1}
    depart_s: 345
    localisation: {mode: ekf}
    anticollision: {enabled: true}
