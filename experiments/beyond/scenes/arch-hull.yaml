# The arch of meshes/scenes/arch.stl (a Π gate, origin at the centre of its opening; made
# by scripts/make_obstacle.py) scaled by 1.4, so its opening is 0.364 m wide (x) and high (z)
# with 0.07 m bars and 0.084 m depth, placed with the opening centred on (0, 0.6, 0.5):
# x in [-0.18, 0.18], z in [0.32, 0.68], slab y in [0.56, 0.64]. paths/through-arch.yaml
# goes through it. Here the arch is ONE convex hull (the paper's choice for a non-convex
# mesh): the hull fills the opening. (At scale 1, meshes/scenes/arch_hull.yaml, the opening
# is too narrow for the iiwa's forearm at d_min = 0.02 m even when decomposed.)
# Units: metres and radians.
obstacles:
  - name: arch
    mesh: ../../../meshes/scenes/arch.stl
    scale: 1.4
    position: [0.0, 0.6, 0.5]
