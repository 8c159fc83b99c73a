"""The arm beside the workbench: kinematics, the loaded robot and its IK, capability maps and the
feasibility gate of a palm pose."""
