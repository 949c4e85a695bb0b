# The demo with a fault: one pedestrian in five wears a reflective jacket (moving reflectors the scanner takes for poles).
# Compare with scenarios/demo.yaml (the README's fault table).
name: demo_reflective_jackets
network: ../../networks/old_town/old_town.net.xml
poles: ../../networks/old_town/poles.geojson      # 322 reflective poles, 50 m apart
duration_s: 720
seed: 1
step_length_s: 0.1
demand:
  pedestrians_per_hour: 1500
  vehicles_per_hour: 300
  bicycles_per_hour: 60
  route_files: []
cybercars:
  - id: cc0   # west to east, through the cloister, past the lights of Porte Guillaume
    route: {from_edge: bd_Chasles_2, to_edge: bd_de_la_Courtille_3}
    depart_s: 20
    cruise_speed_mps: 4.0
    localisation: {mode: ekf}
  - id: cc1   # south to north, round Place Marceau and through the cloister
    route: {from_edge: rue_Noel_Ballay_2, to_edge: bd_Maurice_Viollette_2_r}
    depart_s: 30
    cruise_speed_mps: 4.0
    localisation: {mode: ekf}
faults:
  - {type: reflective_jackets, fraction: 0.2}
