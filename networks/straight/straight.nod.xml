<?xml version="1.0" encoding="UTF-8"?>
<!--
    straight: a straight two-way test track, 500.0 m from A (0,0) to B (500,0).
    Net origin (0,0) = UTM zone 31N (EPSG:32631) E 387500 / N 5366000 = lon 1.478953, lat 48.437088
    (south-west of Chartres, France); the road runs due east (grid east of UTM zone 31).
    A and B are dead ends; netconvert builds turnarounds there (lane lengths stay 500.00 m).
-->
<nodes>
    <location netOffset="-387500.00,-5366000.00" convBoundary="0.00,0.00,500.00,0.00"
              origBoundary="1.478953,48.437088,1.485710,48.437177"
              projParameter="+proj=utm +zone=31 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>

    <node id="A" x="0" y="0" type="priority"/>
    <node id="B" x="500" y="0" type="priority"/>
</nodes>
