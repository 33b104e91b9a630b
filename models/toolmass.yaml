# Tool mass on springs (paper section 4.1): a support whose x and y motion
# is prescribed (two actuated prismatic joints) carries a 200 kg tool mass
# through x and y springs (100 kN/m) and dampers (4 kN.s/m), modelled as two
# unactuated prismatic joints.  Everything moves in the horizontal plane;
# the tool axis (TCP z) points down, -z.
# The two carriages weigh 50 kg each: with a massless support the mass
# matrix would be singular (support and tool coordinates both move the same
# 200 kg).  Their value does not change the tool's response to a prescribed
# motion, only the drive forces.  DOF order: support_x, support_y, tool_x,
# tool_y.  See docs/models.md.
name: toolmass
description: 200 kg tool mass on x/y springs, support with prescribed x/y motion
gravity: [0, 0, -9.81]
bodies:
  - name: support_x
    parent: base
    joint: {type: prismatic, axis: [1, 0, 0]}
    mass: 50
  - name: support_y
    parent: support_x
    joint: {type: prismatic, axis: [0, 1, 0]}
    mass: 50
  - name: tool_x
    parent: support_y
    joint: {type: prismatic, axis: [1, 0, 0], actuated: false, k: 1.0e5,
            d: 4.0e3}
  - name: tool_y
    parent: tool_x
    joint: {type: prismatic, axis: [0, 1, 0], actuated: false, k: 1.0e5,
            d: 4.0e3}
    mass: 200
tcp: {body: tool_y, xyz: [0, 0, 0], rpy: [pi, 0, 0]}
poses:
  milling: [0, 0]
