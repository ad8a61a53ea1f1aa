"""``insectmodel virtual-lab``: make animal folders from parameter files, or regenerate A-J.

    insectmodel virtual-lab --params p.yaml --seed 7 --out raw_data/K
    insectmodel virtual-lab --table-4-1 A --seed 101 --out raw_data/A
    insectmodel virtual-lab --regenerate            # raw_data/A..J + ground truth, seeds from config
    insectmodel virtual-lab ... --no-noise          # noise-free ("ideal") recording

A parameter file is YAML with ``hill:`` (the ten Table 4.1 names, optional c_pos) and an optional
``virtual_muscle:`` mapping overriding the drawn non-Hill properties (see docs/virtual-lab.md).
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import yaml

from .generate import generate_animal, make_animal, write_ground_truth
from .params import read_params_file
from .settings import load_settings

log = logging.getLogger(__name__)

PACKAGE_GROUND_TRUTH = Path(__file__).resolve().parent / "ground_truth"


def _config(path: str) -> dict:
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: config file is missing")
    cfg = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
    if "virtual_lab" not in cfg:
        raise ValueError(f"{p}: no 'virtual_lab:' section")
    return cfg


def regenerate(config_path: str = "config/config.yaml", raw_dir: str | None = None,
               ground_truth_dir: str | Path = PACKAGE_GROUND_TRUTH, animals=None, noise: bool = True) -> list[str]:
    """Regenerate the committed animals (seeds from the config's virtual_lab.seeds)."""
    cfg = _config(config_path)
    vl = cfg["virtual_lab"]
    settings = load_settings(vl["settings"])
    raw = Path(raw_dir or cfg.get("raw_data_dir", "raw_data"))
    done = []
    for animal, seed in sorted(vl["seeds"].items()):
        if animals and animal not in animals:
            continue
        t0 = time.time()
        va = make_animal(animal, int(seed), settings)
        generate_animal(va, int(seed), raw / animal, noise=noise, settings=settings)
        if ground_truth_dir is not None:
            write_ground_truth(va, int(seed), settings, Path(ground_truth_dir) / f"{animal}.yaml")
        print(f"{animal}: seed {seed}, {time.time() - t0:.1f} s -> {raw / animal}", flush=True)
        done.append(animal)
    return done


def _cmd(args: argparse.Namespace) -> int:
    try:
        lever = {"rest_position_mm": args.ddf_rest_position_mm, "invert_position": args.ddf_invert_position,
                 "gear_ratio": args.ddf_gear_ratio}
        if args.export_ddf:
            from .dmc import plans_of_folder, write_session_ddf

            if not args.ddf_dir:
                print("virtual-lab: --export-ddf needs --ddf-dir", file=sys.stderr)
                return 2
            files = write_session_ddf(plans_of_folder(args.export_ddf, load_settings(args.settings)), args.export_ddf,
                                      args.ddf_dir, lever)
            print(f"wrote {len(files)} DMC files of {args.export_ddf} to {args.ddf_dir}")
            return 0
        if args.regenerate:
            regenerate(args.config, args.raw_dir, args.ground_truth_dir or PACKAGE_GROUND_TRUTH,
                       args.animals, noise=not args.no_noise)
            return 0
        if args.out is None or args.seed is None or (args.params is None) == (args.table_4_1 is None):
            print("virtual-lab: give --out, --seed and one of --params / --table-4-1 (or --regenerate)", file=sys.stderr)
            return 2
        settings = load_settings(args.settings)
        out = Path(args.out)
        if args.params:
            animal_id, hill, overrides = read_params_file(args.params)
            va = make_animal(out.name, args.seed, settings, hill=hill, overrides=overrides)
        else:
            va = make_animal(args.table_4_1, args.seed, settings)
            if out.name != args.table_4_1:
                va = make_animal(out.name, args.seed, settings, hill=va.hill)
        generate_animal(va, args.seed, out, noise=not args.no_noise, settings=settings, protocols=args.protocols,
                        ddf_dir=args.ddf_dir, lever=lever)
        gt = Path(args.ground_truth_dir or Path("results") / "virtual_lab" / "ground_truth") / f"{out.name}.yaml"
        write_ground_truth(va, args.seed, settings, gt)
        print(f"wrote {out} (ground truth: {gt})")
        return 0
    except (FileNotFoundError, ValueError, KeyError) as exc:
        print(f"virtual-lab: {exc}", file=sys.stderr)
        return 1


def add_subcommands(sub) -> None:
    p = sub.add_parser("virtual-lab", help="make synthetic animal folders with the virtual lab",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--params", help="YAML parameter file (hill: Table 4.1 names; virtual_muscle: overrides)")
    p.add_argument("--table-4-1", metavar="ANIMAL", help="use the Table 4.1 row of this animal (A-J)")
    p.add_argument("--seed", type=int, help="seed of the parameter draws and the sensor noise")
    p.add_argument("--out", help="animal folder to write (its name is the animal id), e.g. raw_data/K")
    p.add_argument("--no-noise", action="store_true", help="noise-free recording (no sensor noise or drift)")
    p.add_argument("--settings", default=None, help="virtual lab settings (default config/virtual_lab.yaml)")
    p.add_argument("--ground-truth-dir", default=None,
                   help="where to write <animal>.yaml ground truth (default results/virtual_lab/ground_truth; "
                        "with --regenerate: the package's virtual_lab/ground_truth)")
    p.add_argument("--regenerate", action="store_true", help="regenerate raw_data/A..J from config seeds")
    p.add_argument("--config", default="config/config.yaml", help="workflow config (for --regenerate)")
    p.add_argument("--raw-dir", default=None, help="output root for --regenerate (default: config raw_data_dir)")
    p.add_argument("--animals", nargs="*", default=None, help="with --regenerate: only these animals")
    p.add_argument("--protocols", nargs="*", default=None,
                   help="only these protocols (e.g. isometric_twitch quick_release); default: the whole session")
    p.set_defaults(func=_cmd)
    p.add_argument("--ddf-dir", default=None,
                   help="also write the recordings as Aurora DMC .ddf files here (one per trial, no trial sheet; "
                        "import them with insectmodel import-ddf)")
    p.add_argument("--export-ddf", metavar="FOLDER", default=None,
                   help="write an existing virtual-lab animal folder's recordings as DMC files to --ddf-dir")
    p.add_argument("--ddf-rest-position-mm", type=float, default=0.0,
                   help="DMC files: AI0 lever position at rest length (default 0)")
    p.add_argument("--ddf-invert-position", action="store_true", help="DMC files: inverted lever position")
    p.add_argument("--ddf-gear-ratio", type=float, default=1.0, help="DMC files: lever gear ratio")
