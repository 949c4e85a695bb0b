<?xml version="1.0" encoding="UTF-8"?>
<!--
    old_town: hand-designed historic town centre, geo-referenced on the upper town of
    Chartres (Eure-et-Loir, France) around the cathedral Notre-Dame.

    Coordinates are local metres (x east, y north). The net origin (0,0) is
    UTM zone 31N (EPSG:32631) E 387590 / N 5366570, i.e. lon 1.480016, lat 48.442230;
    the centre of the cathedral sits at about (574,602).
    netOffset = minus the UTM coordinates of the origin; old_town.netccfg uses
    offset.disable-normalization so netconvert keeps these coordinates as they are.

    Node types: traffic_light at the four signalised junctions, priority elsewhere
    (no right-before-left, to avoid gridlocks in the simulation).
-->
<nodes>
    <location netOffset="-387590.00,-5366570.00" convBoundary="105.00,85.00,995.00,1010.00"
              origBoundary="1.481412,48.443013,1.493197,48.451490"
              projParameter="+proj=utm +zone=31 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>

    <!-- ring boulevard (clockwise from Place des Epars) -->
    <node id="Epars" x="430" y="90" type="traffic_light"/>
    <node id="Resistance" x="185" y="250" type="priority"/>
    <node id="Famin" x="122" y="420" type="priority"/>
    <node id="Chasles" x="105" y="600" type="priority"/>
    <node id="Chasles_N" x="125" y="725" type="priority"/>
    <node id="Chatelet" x="215" y="880" type="priority"/>
    <node id="Viollette" x="390" y="985" type="priority"/>
    <node id="Drouaise" x="545" y="1010" type="traffic_light"/>
    <node id="Morard" x="860" y="915" type="priority"/>
    <node id="Foulerie" x="962" y="775" type="priority"/>
    <node id="Guillaume" x="995" y="600" type="traffic_light"/>
    <node id="Courtille" x="915" y="285" type="priority"/>
    <node id="St_Pierre" x="705" y="130" type="priority"/>

    <!-- upper town, west and south -->
    <node id="Saint_Michel" x="350" y="245" type="priority"/>
    <node id="Delacroix" x="455" y="225" type="traffic_light"/>
    <node id="Halles" x="320" y="400" type="priority"/>
    <node id="Muret" x="235" y="530" type="priority"/>
    <node id="Pot_Vert" x="245" y="640" type="priority" radius="6"/>
    <node id="Soleil_Or" x="455" y="450" type="priority"/>
    <node id="Poissonnerie" x="375" y="575" type="priority"/>
    <node id="Bois_Merrain" x="320" y="720" type="priority"/>
    <node id="Saint_Eman" x="400" y="738" type="priority"/>
    <node id="Harleville" x="400" y="850" type="priority"/>
    <node id="Cheval_Blanc" x="545" y="790" type="priority"/>
    <node id="Cygne" x="540" y="900" type="priority"/>
    <node id="Cendreuse" x="680" y="880" type="priority"/>
    <node id="Ecuyers" x="700" y="780" type="priority"/>

    <!-- lower town (east, towards the Eure) -->
    <node id="Saint_Andre" x="850" y="760" type="priority"/>
    <node id="Tertre" x="790" y="630" type="priority"/>
    <node id="Grenets" x="760" y="470" type="priority"/>
    <node id="Bourg" x="880" y="470" type="priority" radius="7"/>
    <node id="Tannerie" x="850" y="380" type="priority"/>
    <node id="Pie" x="735" y="370" type="priority"/>
    <node id="Sainte_Meme" x="640" y="245" type="priority"/>
    <node id="Abbaye" x="780" y="250" type="priority"/>

    <!-- pedestrian zone around the cathedral (Cloitre Notre-Dame) -->
    <node id="Parvis" x="470" y="600" type="priority"/>
    <node id="Cloitre_N" x="575" y="680" type="priority"/>
    <node id="Cloitre_E" x="680" y="600" type="priority"/>
    <node id="Cloitre_S" x="575" y="520" type="priority"/>

    <!-- zone gateways (bollards): shared lane on one side, cybercar-only access street with sidewalks on the other -->
    <node id="Changes_borne" x="572" y="468" type="priority"/>
    <node id="Cheval_Blanc_borne" x="553" y="755" type="priority"/>
    <node id="Poissonnerie_borne" x="412" y="590" type="priority"/>
    <node id="Tertre_borne" x="752" y="620" type="priority"/>

    <!-- Place Marceau: one-way ring around a pedestrian plaza -->
    <node id="Marceau_NW" x="562" y="432" type="priority"/>
    <node id="Marceau_NE" x="662" y="440" type="priority"/>
    <node id="Marceau_SE" x="668" y="348" type="priority"/>
    <node id="Marceau_SW" x="555" y="338" type="priority"/>
    <node id="Marceau_c" x="612" y="390"/>
</nodes>
