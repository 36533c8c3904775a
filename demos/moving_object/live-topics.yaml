# The topic map for the simulator served as a robot (semnet simulate --serve, docs/live.md):
# the RFID reads with their strengths, which a std_msgs/String on /rfid cannot carry.
semnet: 1
kind: topic-map
rfid:
  topic: /rfid/reads
  type: semnet_msgs/msg/RfidReads
  fields:
    tags: tags
    strength: strength
