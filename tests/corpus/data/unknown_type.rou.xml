<routes>
    <vehicle id="v1" type="no_such_type" depart="30"><route edges="w2c c2e"/></vehicle>
</routes>
