# @package _global_
# No method preset: the agent and SLAM backend are the ones chosen in the defaults or on the
# command line (`method=MC|FD|DDS|Ours` picks a paired agent + backend instead).
