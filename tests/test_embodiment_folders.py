"""Every built-in embodiment folder has the same shape (menagerie-style)."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "embodiments"
REQUIRED = ["README.md", "LICENSE", "handprint.png", "pyproject.toml"]


@pytest.mark.parametrize("folder", sorted(p for p in ROOT.iterdir() if p.is_dir()), ids=lambda p: p.name)
def test_embodiment_folder_shape(folder):
    for name in REQUIRED:
        assert (folder / name).is_file(), f"{folder.name} lacks {name}"
    package = folder / f"cotograsp_{folder.name}"
    assert (package / "embodiment.yaml").is_file() and list(package.glob("*.urdf"))
    assert "Provenance" in (folder / "README.md").read_text()
    assert f'{folder.name} = "cotograsp_{folder.name}"' in (folder / "pyproject.toml").read_text()
