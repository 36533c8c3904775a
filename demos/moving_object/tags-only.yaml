# A topic map for semnet's own JSON logs that reads the RFID tags and leaves their strengths
# out: the ROS 2 leg of the demo (run.sh, step 2c) compares contexts learned from ROS 2 bags,
# whose /rfid is a std_msgs/msg/String (tags only, no strengths), with contexts learned from
# the same runs' JSON logs read like for like.
semnet: 1
kind: topic-map
rfid:
  topic: /rfid
  fields:
    tags: tags
