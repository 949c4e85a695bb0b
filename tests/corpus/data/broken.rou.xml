<routes>
  <vehicle id="v0" depart="0">
    <route edges="w2c c2e"/>
  </vehicle
</routes>
