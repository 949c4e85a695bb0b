<?xml version="1.0" encoding="UTF-8"?>
<!--
    old_town connection edits. Pedestrian crossings are guessed by netconvert
    (crossings.guess in old_town.netccfg) at every junction with sidewalks.
    At Delacroix the two arms rue_Noel_Ballay_2 and rue_Delacroix leave the junction only ~65 degrees
    apart: the hairpin turns between them are forbidden (too tight for cars; they produced
    junction collisions in the simulation).
-->
<connections>
    <delete from="rue_Noel_Ballay_2_r" to="rue_Delacroix"/>
    <delete from="rue_Delacroix_r" to="rue_Noel_Ballay_2"/>
</connections>
