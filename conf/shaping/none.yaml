# The plain backbone: same loop, no reward shaping.
name: none
