<routes>
    <vehicle id="v1" depart="30"><route edges="w2c e2x"/></vehicle>
</routes>
