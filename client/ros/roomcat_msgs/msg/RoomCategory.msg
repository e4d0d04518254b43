# What roomcatd answered for a room visit streamed by roomcat_ros_bridge:
# one message when the session is accepted, one per progressive answer (after
# each LMVG and image), the final one after ~end_room, and an ERROR when the
# session failed (retrying says whether the bridge streams the visit again).
uint8 ACCEPTED=0
uint8 PROGRESS=1
uint8 FINAL=2
uint8 ERROR=3

std_msgs/Header header     # stamp: when the bridge received the answer
uint8 state
string robot_id
string session_id
string label               # as given to ~start_room (not sent to roomcatd)
string dictionary_version
CategoryDistribution laser
CategoryDistribution vision
CategoryDistribution fused
int32 lmvgs                # short tours (LMVGs) that voted
int32 images               # images that voted
float64 latency_ms         # roomcatd: end of session to answer
float64 end_to_answer_ms   # the bridge: end sent to final answer read (FINAL only)
float64 laser_weight       # w of the linear opinion pool
string[] warnings
string error               # ERROR: what went wrong
bool retrying              # ERROR: the visit is streamed again (attempt below)
int32 attempt              # 1 for the first stream of the visit
