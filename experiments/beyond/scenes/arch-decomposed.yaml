# The arch of arch-hull.yaml (meshes/scenes/arch.stl scaled by 1.4, opening centred on
# (0, 0.6, 0.5)) split into convex parts by CoACD (`decompose: true`, cached on disk after
# the first run): the opening is free. Units: metres and radians.
obstacles:
  - name: arch
    mesh: ../../../meshes/scenes/arch.stl
    scale: 1.4
    decompose: true
    position: [0.0, 0.6, 0.5]
