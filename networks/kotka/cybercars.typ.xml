<?xml version="1.0" encoding="UTF-8"?>
<!-- What cosim changes in SUMO's OSM type maps (read after them): cybercars (class custom1)
     also drive in pedestrian streets, both ways, at 15 km/h. -->
<types>
    <type id="highway.pedestrian" allow="pedestrian custom1" oneway="false" speed="4.17"
          width="3.50"/>
    <type id="highway.living_street" speed="4.17"/>
</types>
