"""The paper's analytic force model (eqs. 1-19), computed from the design's own geometry (numpy only).

- :mod:`.equations`: each equation as a function of SI floats (arrays broadcast), the derived
  forms, and the printed form of eq. 10 where it differs from the derivation;
- :mod:`.geometry`: what the model reads from the geometry, in closed form: the contact area of a
  disk below the soil surface, the disks' inclination and tilt, the cutting width, the masses;
- :mod:`.model`: the soil constants ([mechanics] of a soil file), one design's components with
  their units, and the total resistance ``Y1_resistance_N``; also over arrays of designs (maps).

docs/forces.md derives each equation and lists where the printed forms differ.
"""
