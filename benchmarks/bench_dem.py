"""Benchmark of the DEM-quality mesher: time, triangle count and smallest angle per part and budget.

Prints, for the default design: OCCT's plain tessellation against the DEM mesher
(time, triangles, smallest angle, LIGGGHTS' verdict), then the triangle count
that each mesh budget (deflection x max edge) costs. Run: python benchmarks/bench_dem.py
"""

from __future__ import annotations

import time


def main() -> None:
    from opener_cad.design import Design
    from opener_cad.mesh.occt import tessellate
    from opener_cad.mesh.quality import stored_quality as check_mesh
    from opener_cad.mesh.remesh import dem_mesh
    from opener_cad.parts import build_parts
    from opener_cad.tolerances import Tolerances

    parts = build_parts(Design())
    dem_mesh(parts["seed_baffle"])  # imports and first-call costs out of the figures
    print("default design, deflection 0.05 mm, no edge limit")
    print(f"{'part':<12} {'OCCT tris':>9} {'min deg':>8} {'ok':>3} {'s':>6} | {'DEM tris':>8} {'min deg':>8} {'ok':>3} {'s':>6}")
    total = [0.0, 0.0]
    for name, solid in parts.items():
        t = time.perf_counter()
        plain = check_mesh(tessellate(solid))
        t1 = time.perf_counter()
        dem = check_mesh(dem_mesh(solid))
        t2 = time.perf_counter()
        total[0] += t1 - t
        total[1] += t2 - t1
        print(f"{name:<12} {plain.triangles:>9} {plain.min_angle_deg:>8.3f} {'yes' if plain.valid else 'no':>3} "
              f"{t1 - t:>6.3f} | {dem.triangles:>8} {dem.min_angle_deg:>8.3f} {'yes' if dem.valid else 'no':>3} "
              f"{t2 - t1:>6.3f}")
    print(f"{'all parts':<12} {'':>9} {'':>8} {'':>3} {total[0]:>6.3f} | {'':>8} {'':>8} {'':>3} {total[1]:>6.3f}")
    print()
    print("mesh budget: total triangles (smallest angle, deg; seconds) of the five parts")
    edges = (None, 25.0, 10.0)
    print(f"{'deflection':>10} " + " ".join(f"{('max edge ' + (f'{e:g} mm' if e else 'none')):>26}" for e in edges))
    for tol in (0.2, 0.1, 0.05, 0.02):
        cells = []
        for e in edges:
            t = time.perf_counter()
            qs = [check_mesh(dem_mesh(s, Tolerances(mesh_deflection=tol), e)) for _, s in parts.items()]
            dt = time.perf_counter() - t
            cells.append(f"{sum(q.triangles for q in qs):>7} ({min(q.min_angle_deg for q in qs):4.1f}; {dt:5.2f} s)"
                         + ("" if all(q.valid for q in qs) else " FAIL"))
        print(f"{tol:>7g} mm " + " ".join(f"{c:>26}" for c in cells))


if __name__ == "__main__":
    main()
