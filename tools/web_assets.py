"""Copy the live design page's JavaScript libraries from node_modules/ into the package (run by `make`).

`npm ci` installs the packages of package.json at the versions package-lock.json pins, from the npm
registry; this script copies the files package.json's "opener-cad-vendor" lists, with each package's
licence, into opener_cad/serve/web/vendor/ (flat: setuptools ships one data folder) and writes
vendor/files.json, the table from each file's URL path to its copy that the server serves it by
(opener_cad/serve/app.py). Nothing is fetched when the page runs.

    python3 tools/web_assets.py
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VENDOR = ROOT / "opener_cad" / "serve" / "web" / "vendor"


def flat_name(package: str, path: str) -> str:
    """The copy's file name: the URL path with '/' as '__' (three/build/three.module.js ->
    three__build__three.module.js)."""
    return f"{package}/{path}".replace("/", "__")


def main() -> int:
    spec = json.loads((ROOT / "package.json").read_text(encoding="utf-8"))["opener-cad-vendor"]
    table = {"files": {}, "packages": {}}
    VENDOR.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=".vendor.", dir=VENDOR.parent))
    stage.chmod(0o755)
    try:
        for package, entry in spec.items():
            source = ROOT / "node_modules" / package
            meta_path = source / "package.json"
            if not meta_path.is_file():
                print(f"web_assets: error: {meta_path.relative_to(ROOT)} missing: run 'npm ci' first", file=sys.stderr)
                return 2
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
            licence = flat_name(package, entry["licence_file"]) + ".txt"
            shutil.copyfile(source / entry["licence_file"], stage / licence)
            table["packages"][package] = {"version": meta["version"], "license": meta.get("license", ""),
                                          "licence_file": licence}
            for path in entry["files"]:
                name = flat_name(package, path)
                shutil.copyfile(source / path, stage / name)
                table["files"][f"{package}/{path}"] = name
        note = VENDOR / "README.txt"  # the one file of vendor/ kept in git
        if note.is_file():
            shutil.copyfile(note, stage / note.name)
        (stage / "files.json").write_text(json.dumps(table, indent=2) + "\n", encoding="utf-8")
        old = VENDOR.with_name(".vendor.old")
        if VENDOR.exists():
            shutil.rmtree(old, ignore_errors=True)
            VENDOR.rename(old)
        stage.rename(VENDOR)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    print(f"web_assets: {len(table['files'])} files of {', '.join(table['packages'])} in "
          f"{VENDOR.relative_to(ROOT)}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
