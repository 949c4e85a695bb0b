# Mixed traffic in the old town: dense pedestrians in the pedestrian zone round the cathedral
# and at the crossings, cars and bicycles, and four cybercars, two of them crossing the zone,
# one looping round the cloister, one through the lights of rue Delacroix. Compare the cost
# of anticollision:
#   cosim sweep scenarios/anticollision/old_town_mixed.yaml --seeds 1-20 \
#     --set cybercars.*.anticollision.enabled=true,false --out runs/old_town_mixed
name: old_town_mixed
network: ../../networks/old_town/old_town.net.xml
poles: ../../networks/old_town/poles.geojson
duration_s: 900
seed: 1
demand:
  pedestrians_per_hour: 5000
  vehicles_per_hour: 400
  bicycles_per_hour: 120
cybercars:
  - id: cc0   # west to east through the cloister
    route: {from_edge: bd_Chasles_2, to_edge: bd_de_la_Courtille_3}
    depart_s: 60
  - id: cc1   # south to north through the cloister
    route: {from_edge: rue_Noel_Ballay_2, to_edge: bd_Maurice_Viollette_2_r}
    depart_s: 90
  - id: loop  # round the cathedral, in the pedestrian zone, until the end
    route:
      edges: [cloitre_Notre_Dame_S, cloitre_Notre_Dame_SE, cloitre_Notre_Dame_NE,
              cloitre_Notre_Dame_N]
      loop: true
    depart_s: 120
    cruise_speed_mps: 3.0
  - id: cc3   # through the signalised junction of rue Noel Ballay / rue Delacroix
    route: {from_edge: rue_Noel_Ballay_1, to_edge: rue_du_Bois_Merrain_2_r}
    depart_s: 150
