<?xml version="1.0" encoding="UTF-8"?>
<!--
    tiny: small synthetic test network (geo-referenced in Chartres, France, for realism only).

    Net origin (0,0) = UTM zone 31N (EPSG:32631) E 388000 / N 5366800 = lon 1.485496, lat 48.444371.

                 R(200,380) <============ Q(300,380)
                    ||       q2r            /\
                r2n ||                      || p2q      one-way block, counter-clockwise
                    \/       n2p            ||
                 N(200,300) ============> P(300,300)
                   /\ ||                    /\  zn2p  access street (custom1 only + sidewalk)
                   || ||                 ZN(300,275)   bollard
               n2c || || c2n                ||  zone  pedestrian zone (pedestrian + custom1)
                   || ||                 ZS(300,225)   bollard
                   || \/                    ||  e2zs  access street (custom1 only + sidewalk)
    W(100,200) === C(200,200) ============ E(300,200) === X(350,200)
       w2c / c2w   /\ ||    c2e / e2c          e2x / x2e
               s2c || || c2s
                   || \/
                 S(200,100)

    C is a priority crossroads (main road W-E); W, S and X are dead ends (turnarounds).
    The shared zone lane meets the roads only at the bollard nodes ZS/ZN (simple straight
    transitions), never directly at a road junction.
-->
<nodes>
    <location netOffset="-388000.00,-5366800.00" convBoundary="100.00,100.00,350.00,380.00"
              origBoundary="1.486821,48.445289,1.490126,48.447851"
              projParameter="+proj=utm +zone=31 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>

    <node id="C" x="200" y="200" type="priority"/>
    <node id="W" x="100" y="200" type="priority"/>
    <node id="E" x="300" y="200" type="priority"/>
    <node id="X" x="350" y="200" type="priority"/>
    <node id="S" x="200" y="100" type="priority"/>
    <node id="N" x="200" y="300" type="priority"/>
    <node id="P" x="300" y="300" type="priority"/>
    <node id="Q" x="300" y="380" type="priority"/>
    <node id="R" x="200" y="380" type="priority"/>
    <node id="ZS" x="300" y="225" type="priority"/>
    <node id="ZN" x="300" y="275" type="priority"/>
</nodes>
