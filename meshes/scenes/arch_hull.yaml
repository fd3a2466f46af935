# The arch of arch.yaml as ONE convex hull (the paper's choice for a non-convex mesh): the
# hull fills the opening (x in [-0.13, 0.13], z in [0.17, 0.43], slab y in [0.52, 0.58]), so a
# path through the opening is blocked. Compare with arch.yaml (decompose: true).
# Units: metres and radians.
obstacles:
  - name: arch
    mesh: arch.stl
    position: [0.0, 0.55, 0.3]
