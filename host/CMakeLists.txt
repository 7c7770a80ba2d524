# host/: the host computer of the loop (DESIGN §2, §10) — triangulate → gate → filter → packet.
# It sees what a real host sees: core, the PIPE's types, tracking and the arm's kinematics from
# control; never render or world (tests/host checks the link line).
trackgrasp_module(host DEPS trackgrasp::core trackgrasp::pipe_emu trackgrasp::tracking
                  trackgrasp::control)
