description: Point clouds played from a bag (tests/dds)
parameters:
  bag: clouds
nodes:
  - name: player
    type: bag.player
    options: {bag: $(bag)}
    outputs: {CLOUD: lidar/cloud}
