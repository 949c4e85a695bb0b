<?xml version="1.0" encoding="UTF-8"?>
<!--
    old_town street classes. Speeds in m/s (13.89 = 50 km/h, 8.33 = 30 km/h, 5.56 = 20 km/h,
    4.17 = 15 km/h). Sidewalk widths are set explicitly on every edge (old_town.edg.xml).
    Ordinary roads: passenger bicycle delivery bus custom1 (custom1 = cybercars).
    Pedestrian zone: pedestrian custom1 on one shared lane (no sidewalk).
-->
<types>
    <type id="boulevard"      priority="6" numLanes="2" speed="13.89" width="3.25" allow="passenger bicycle delivery bus custom1"/>
    <type id="place"          priority="5" numLanes="1" speed="5.56"  width="3.50" allow="passenger bicycle delivery bus custom1"/>
    <type id="rue_principale" priority="4" numLanes="1" speed="8.33"  width="3.25" allow="passenger bicycle delivery bus custom1"/>
    <type id="rue"            priority="3" numLanes="1" speed="8.33"  width="3.00" allow="passenger bicycle delivery bus custom1"/>
    <type id="ruelle"         priority="2" numLanes="1" speed="5.56"  width="2.50" allow="passenger bicycle delivery bus custom1"/>
    <type id="zone_pietonne"  priority="1" numLanes="1" speed="4.17"  width="3.50" allow="pedestrian custom1"/>
    <type id="acces_zone"     priority="1" numLanes="1" speed="5.56"  width="3.00" allow="custom1"/>
    <type id="allee_pietonne" priority="1" numLanes="1" speed="2.78"  width="3.00" allow="pedestrian"/>
</types>
