"""Files of generated data sets, written so that an interruption loses nothing: HDF5 files
and the manifest go to a temporary name and are renamed into place when complete."""

import json
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from perception.atomic_files import atomic_path, write_text_atomically
from perception.errors import InputError

__all__ = ["check_manifest", "write_hdf5"]


def write_hdf5(path: Path, arrays: dict[str, np.ndarray], attrs: dict,
               compress_above_ndim: int | None = None) -> None:
    """One HDF5 file of `arrays` and `attrs`, renamed into place; arrays with more than
    `compress_above_ndim` dimensions are gzip-compressed (None: none)."""
    with atomic_path(path) as temporary, h5py.File(temporary, "w") as file:
        for key, value in arrays.items():
            compress = compress_above_ndim is not None and value.ndim > compress_above_ndim
            file.create_dataset(key, data=value, compression="gzip" if compress else None)
        file.attrs.update(attrs)


def check_manifest(out_dir: Path, name: str, wanted: dict,
                   mismatch: Callable[[dict], str]) -> None:
    """Writes `wanted` as `out_dir/name` when absent; else it must equal what is there
    (`mismatch(found)` says why not): a resumed run continues the same data set."""
    manifest = out_dir / name
    if manifest.exists():
        try:
            found = json.loads(manifest.read_text())
        except (OSError, json.JSONDecodeError) as error:
            raise InputError(f"{manifest}: unreadable ({error})") from error
        if found != wanted:
            raise InputError(mismatch(found))
    else:
        write_text_atomically(manifest, json.dumps(wanted, indent=2) + "\n")
