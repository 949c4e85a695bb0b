<?xml version="1.0" encoding="UTF-8"?>
<!--
    tiny: the only pedestrian crossing, a zebra (pedestrians have priority) over the east arm
    of the crossroads C (edges c2e and e2c). netconvert names it :C_c0.
-->
<connections>
    <crossing node="C" edges="c2e e2c" priority="true" width="4.00"/>
</connections>
