"""A study folder and its summary record for the report's tests: real PNG and
GIF pictures drawn here, every section's record filled in, a failed design
and a failed CFD case; and a reader of the page's tags."""

from html.parser import HTMLParser
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

EVIL = "<script>alert('x')</script> & c.1"


def png(path: Path, title: str) -> Path:
    figure = Figure(figsize=(2.0, 1.5), dpi=40)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    axes.plot([0, 1, 2], [0, 1, 0.5])
    axes.set_title(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, format="png")
    return path


def gif(path: Path, frames: int = 3) -> Path:
    images = [Image.new("RGB", (40, 30), (60 * i, 120, 255 - 60 * i)) for i in range(frames)]
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=100, loop=0)
    return path


def text_file(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def design_row(name, folder, status="built", preview=True, **extra):
    row = {"name": name, "status": status, "folder": folder,
           "preview": f"{folder}/preview.png" if preview else None, "n_ribs": 2, "rim_m": 0.0021,
           "film": "semi-cylinder", "arch": "short", "style": 1, "frontal_area_m2": 17.5e-4,
           "frame_mass_kg": 0.8123e-3}
    row.update(extra)
    return row


def rank_row(design, rank, cd_source="cfd", **extra):
    row = {"design": design, "status": "ok", "frontal_area_m2": 17.5e-4, "cd": 1.384, "cd_source": cd_source,
           "tau_point_Nm": 24.98e-3, "tau_distributed_Nm": 27.31e-3, "tau_amv_Nm": 26.02e-3,
           "max_balance_angle_deg": 41.25, "rank": rank}
    row.update(extra)
    return row


def make_study(out: Path) -> tuple[dict, list[Path]]:
    """A realistic study folder and its summary record; also the pictures it holds."""
    pictures = [
        png(out / "designs/a.1/preview.png", "a.1"),
        png(out / "designs/b.1/preview.png", "b.1"),
        png(out / "cfd/a.1/convergence.png", "C_d"),
        png(out / "ranking.png", "ranking"),
        png(out / "gears/pair.png", "pair"),
        png(out / "gears/ratio.png", "ratio"),
        png(out / "gears/torque.png", "torque"),
        gif(out / "gears/animation.gif"),
        png(out / "prints/renders/frame.png", "frame"),
    ]
    for name in ("a.1", "b.1"):
        text_file(out / f"designs/{name}/design.json", "{}\n")
    text_file(out / "designs/c.1/build.log", "Traceback: boolean failed\n")
    text_file(out / "cfd/a.1/case.json", "{}\n")
    text_file(out / "cfd/b.1/log.simpleFoam", "FOAM FATAL ERROR\n")
    text_file(out / "ranking.csv", "rank,design\n1,a.1\n")
    text_file(out / "prints/manifest.json", "{}\n")
    text_file(out / "prints/frame.stl", "solid frame\nendsolid frame\n")
    summary = {
        "study": {"name": "rig study", "source": "studies/rig.toml",
                  "inputs": {"limits": {"frame_length_m": 0.12, "max_width_m": 0.05, "min_rim_m": 0.002},
                             "designs": [{"name": "a.1", "film": "semi-cylinder"}, {"name": "b.1"}],
                             "cfd": {"enabled": True, "preset": "coarse"}, "tags": ["rig", "2024"]}},
        "frame_optimisation": {
            "limits": {"frame_length_m": 0.12, "max_width_m": 0.05, "max_reach_m": None, "max_ribs": 8},
            "candidates": [
                {"n_ribs": 2, "feasible": True, "rim_m": 0.0021, "rib_m": 0.0579, "area_m2": 17.50e-4,
                 "width_m": 0.05, "reach_m": 0.0456, "active_constraints": ["width", "min_rim"]},
                {"n_ribs": 3, "feasible": True, "rim_m": 0.002, "rib_m": 0.038, "area_m2": 15.1e-4,
                 "width_m": 0.05, "reach_m": 0.05, "active_constraints": ["reach"]},
                {"n_ribs": 8, "feasible": False, "reason": "rim tips collide"},
            ],
            "best": {"n_ribs": 2, "rim_m": 0.0021, "rib_m": 0.0579, "area_m2": 17.50e-4},
        },
        "designs": [
            design_row("a.1", "designs/a.1"),
            design_row("b.1", "designs/b.1", status="current"),
            design_row(EVIL, "designs/c.1", status="failed", preview=False, error="film boolean failed",
                    log="designs/c.1/build.log"),
        ],
        "cfd": {"enabled": True, "available": True, "note": "", "preset": "coarse", "cases": [
            {"design": "a.1", "case": "cfd/a.1", "status": "converged", "cd": 1.384, "iterations": 812,
             "cells": 123456, "wall_time_s": 95.2, "convergence_plot": "cfd/a.1/convergence.png"},
            {"design": "b.1", "case": "cfd/b.1", "status": "failed", "cd": None, "iterations": 12,
             "cells": 120000, "wall_time_s": 3.1, "convergence_plot": None, "reason": "solver diverged",
             "log": "cfd/b.1/log.simpleFoam"},
        ]},
        "ranking": {
            "metric": "tau_amv_Nm", "omega_rad_per_s": 150.0, "tail_radius_m": 0.05, "speed_m_per_s": 7.5,
            "csv": "ranking.csv", "plot": "ranking.png",
            "rows": [rank_row("b.1", 2, cd_source="catalogue", tau_amv_Nm=21.0e-3, measured_torque_Nm=20.56e-3,
                               cd_effective=3.1, error_point=0.05, error_distributed=0.3283, error_amv=0.0214),
                     # A CFD C_d with its uncertainty, which the torques inherit.
                     rank_row("a.1", 1, cd_source="cfd (ci preset, converged)", cd_uncertainty=0.0692,
                              cd_uncertainty_source="preset ci", torque_uncertainty_Nm=1.30e-3,
                              not_separated_count=0, not_separated_from=[], metric="tau_amv",
                              measured_torque_Nm=24.98e-3, cd_effective=3.4, error_point=-0.12,
                              error_distributed=0.0933, error_amv=0.0416)],
            "separation": {"metric": "tau_amv", "designs_ranked": 2, "designs_with_uncertainty": 1, "pairs": 0,
                           "not_separated_pairs": 0},
            "agreement": {"spearman": 0.9, "agrees": ["a.1"], "disagrees": ["b.1"], "designs": 2, "pairs": 1,
                          "discordant": 0, "discordant_pairs": [], "pairs_with_uncertainty": 0,
                          "not_separated_pairs": 0, "discordant_not_separated_pairs": 0,
                          "text": "The CFD ranking matches the rig's except b.1: Spearman rho = 0.9."},
        },
        "gears": {"enabled": True, "status": "built", "folder": "gears", "verdict": "usable",
                  "working_range_rad": [0.0, 2.6179938779914944], "pitch_working_range_rad": [0.1, 2.5],
                  "module_m": 0.0005, "teeth": {"driving": 21, "driven": 19, "pressure_angle_deg": 20.0},
                  "warnings": ["tooth 7 near undercut"], "reasons": [],
                  "pictures": {"pair": "gears/pair.png", "ratio": "gears/ratio.png", "torque": "gears/torque.png",
                               "animation": "gears/animation.gif"}},
        "prints": {"manifest": "prints/manifest.json", "printer": {"name": "MK3S", "nozzle_mm": 0.4},
                   "parts": [
                       {"part": "frame", "file": "prints/frame.stl", "material": "PLA", "volume_m3": 1.234e-6,
                        "mass_kg": 1.53e-3, "bbox_mm": [120.0, 50.0, 2.0], "watertight": True, "sliced": True,
                        "print_time_s": 3720, "filament_g": 1.6, "problems": []},
                       {"part": "film", "file": "prints/film.stl", "material": "TPU", "volume_m3": 0.5e-6,
                        "mass_kg": 0.6e-3, "bbox_mm": [60.0, 40.0, 15.5], "watertight": False, "sliced": False,
                        "print_time_s": None, "filament_g": None, "problems": ["not watertight"]},
                   ],
                   "renders": {"frame": "prints/renders/frame.png"}},
        "warnings": [f"design {EVIL} failed and is not ranked: film boolean failed",
                     "CFD case b.1 failed and is not ranked: solver diverged"],
        "timing": {"frames": 0.4, "designs": 12.5, "cfd": 4000.0},
    }
    return summary, pictures


class Page(HTMLParser):
    """The tags, image sources, link targets and headings of a page."""

    def __init__(self):
        super().__init__()
        self.images, self.hrefs, self.tags, self.headings, self.body = [], [], [], [], {}
        self._heading = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if tag == "img":
            self.images.append(attrs.get("src", ""))
        if tag == "a":
            self.hrefs.append(attrs.get("href", ""))
        if tag == "body":
            self.body = attrs
        if tag in ("h1", "h2"):
            self._heading = ""

    def handle_data(self, data):
        if self._heading is not None:
            self._heading += data

    def handle_endtag(self, tag):
        if tag in ("h1", "h2") and self._heading is not None:
            self.headings.append(self._heading)
            self._heading = None


def parse_page(text: str) -> Page:
    page = Page()
    page.feed(text)
    return page
