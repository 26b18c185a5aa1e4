#!/usr/bin/env python3
"""Convert the official FLAME model to the .npz that Listener Studio reads (docs/face.md).

FLAME's licence forbids redistributing it, so Listener Studio ships no FLAME file. If you have
registered at https://flame.is.tue.mpg.de and downloaded the model, convert it once:

    python3 scripts/flame_to_npz.py generic_model.pkl flame.npz \
        [--landmarks landmark_embedding.npy] [--num-shape 300]

and point the studio or `listener-cli render --face flame.npz` at the result.

Input: generic_model.pkl of FLAME 2019 or 2020 (a Python 2 pickle of a dict holding numpy
arrays, chumpy arrays and a scipy.sparse joint regressor). Only numpy is needed: chumpy and
scipy objects are read through small stand-in classes, so neither has to be installed (if they
are, they are not used).

Optional --landmarks: a 68-point landmark embedding, either DECA's landmark_embedding.npy (a
pickled dict with full_lmk_faces_idx (1, 68) and full_lmk_bary_coords (1, 68, 3)) or any
.npy/.pkl dict with lmk_faces_idx / lmk_face_idx (68,) and lmk_bary_coords / lmk_b_coords
(68, 3). FLAME's own flame_static_embedding.pkl has only 51 points (no jaw contour) and is
rejected.

Output keys (float32 / int64), V vertices, J joints, F triangles, K = S + E blendshapes:
    v_template (V, 3), shapedirs (V, 3, K), posedirs (V, 3, 9 (J - 1)), J_regressor (J, V)
    dense, weights (V, J), kintree_table (2, J) with the root's parent -1, f (F, 3),
    num_shape () = S, and optionally lmk_faces_idx (68,), lmk_bary_coords (68, 3).
"""

import argparse
import pickle
import sys

try:
    import numpy as np
except ImportError:  # pragma: no cover - depends on the user's machine
    sys.exit("flame_to_npz.py needs numpy (pip install numpy or apt install python3-numpy)")


class _Stub:
    """Stands in for chumpy and scipy.sparse classes while unpickling."""

    def __init__(self, *args, **kwargs):
        self._args = args

    def __setstate__(self, state):
        if isinstance(state, dict):
            self.__dict__.update(state)
        else:
            self.__dict__["_state"] = state


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if module.startswith("chumpy") or module.startswith("scipy"):
            return type(name, (_Stub,), {"_module": module})
        return super().find_class(module, name)


def _to_array(value, key):
    """numpy array from an ndarray, a chumpy Ch (value in .x) or a scipy sparse matrix."""
    if isinstance(value, np.ndarray):
        return value
    if isinstance(value, _Stub):
        d = value.__dict__
        if "x" in d:  # chumpy.Ch keeps its value in x
            return _to_array(d["x"], key)
        if "indptr" in d and "indices" in d and "data" in d:  # scipy csc/csr matrix
            shape = d.get("_shape", d.get("shape"))
            dense = np.zeros(shape, dtype=np.float64)
            data, indices, indptr = (np.asarray(d[k]) for k in ("data", "indices", "indptr"))
            csc = type(value).__name__.startswith("csc")
            for outer in range(len(indptr) - 1):
                for p in range(indptr[outer], indptr[outer + 1]):
                    if csc:
                        dense[indices[p], outer] += data[p]
                    else:
                        dense[outer, indices[p]] += data[p]
            return dense
        raise SystemExit("%s: cannot convert a %s.%s object to an array"
                         % (key, value._module, type(value).__name__))
    if hasattr(value, "toarray"):  # a real scipy matrix when scipy is installed
        return np.asarray(value.toarray())
    if hasattr(value, "r"):  # a real chumpy object when chumpy is installed
        return np.asarray(value.r)
    return np.asarray(value)


def _load_pickle(path):
    with open(path, "rb") as f:
        return _Unpickler(f, encoding="latin1").load()


def _load_landmarks(path):
    if path.endswith(".npy"):
        data = np.load(path, allow_pickle=True, encoding="latin1")
        data = data.item() if data.dtype == object and data.shape == () else data
    else:
        data = _load_pickle(path)
    if not isinstance(data, dict):
        raise SystemExit("%s: expected a dict of landmark arrays" % path)
    for idx_key, bary_key in (("full_lmk_faces_idx", "full_lmk_bary_coords"),
                              ("lmk_faces_idx", "lmk_bary_coords"),
                              ("lmk_face_idx", "lmk_b_coords")):
        if idx_key in data and bary_key in data:
            idx = _to_array(data[idx_key], idx_key).reshape(-1).astype(np.int64)
            bary = _to_array(data[bary_key], bary_key).reshape(-1, 3).astype(np.float32)
            if idx.shape[0] != 68 or bary.shape[0] != 68:
                raise SystemExit("%s: %s has %d points; Listener Studio needs the 68-point "
                                 "embedding (e.g. DECA's landmark_embedding.npy)"
                                 % (path, idx_key, idx.shape[0]))
            return idx, bary
    raise SystemExit("%s: no 68-point landmark keys (full_lmk_faces_idx + full_lmk_bary_coords, "
                     "or lmk_faces_idx + lmk_bary_coords); found %s" % (path, sorted(data)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("model", help="FLAME generic_model.pkl")
    parser.add_argument("out", help="output .npz")
    parser.add_argument("--landmarks", help="68-point landmark embedding (.npy or .pkl)")
    parser.add_argument("--num-shape", type=int, default=None,
                        help="identity components at the start of shapedirs (default: 300 when "
                             "shapedirs has 400 components, as in FLAME 2019/2020)")
    args = parser.parse_args()

    model = _load_pickle(args.model)
    if not isinstance(model, dict):
        raise SystemExit("%s: expected a pickled dict (the FLAME generic model)" % args.model)
    for key in ("v_template", "shapedirs", "posedirs", "J_regressor", "weights",
                "kintree_table", "f"):
        if key not in model:
            raise SystemExit("%s: missing key '%s'" % (args.model, key))

    v_template = _to_array(model["v_template"], "v_template").astype(np.float32)
    shapedirs = _to_array(model["shapedirs"], "shapedirs").astype(np.float32)
    posedirs = _to_array(model["posedirs"], "posedirs").astype(np.float32)
    j_regressor = _to_array(model["J_regressor"], "J_regressor").astype(np.float32)
    weights = _to_array(model["weights"], "weights").astype(np.float32)
    kintree = _to_array(model["kintree_table"], "kintree_table").astype(np.int64)
    faces = _to_array(model["f"], "f").astype(np.int64)

    num_vertices = v_template.shape[0]
    num_joints = kintree.shape[1]
    # The root's parent is stored as 2^32 - 1 (uint32 -1); write -1.
    kintree[0, (kintree[0] < 0) | (kintree[0] >= num_joints)] = -1
    if posedirs.ndim == 2:  # some exports flatten to (V * 3, P)
        posedirs = posedirs.reshape(num_vertices, 3, -1)

    num_components = shapedirs.shape[2]
    num_shape = args.num_shape
    if num_shape is None:
        num_shape = 300 if num_components == 400 else max(num_components - 100, 0)
    if not 0 <= num_shape <= num_components:
        raise SystemExit("--num-shape %d is outside 0..%d" % (num_shape, num_components))

    expected = {
        "v_template": (num_vertices, 3),
        "shapedirs": (num_vertices, 3, num_components),
        "posedirs": (num_vertices, 3, 9 * (num_joints - 1)),
        "J_regressor": (num_joints, num_vertices),
        "weights": (num_vertices, num_joints),
        "f": (faces.shape[0], 3),
    }
    arrays = {
        "v_template": v_template,
        "shapedirs": shapedirs,
        "posedirs": posedirs,
        "J_regressor": j_regressor,
        "weights": weights,
        "kintree_table": kintree,
        "f": faces,
        "num_shape": np.array(num_shape, dtype=np.int64),
    }
    for key, shape in expected.items():
        if arrays[key].shape != shape:
            raise SystemExit("%s: key '%s': expected shape %s, found %s"
                             % (args.model, key, shape, arrays[key].shape))
    if args.landmarks:
        arrays["lmk_faces_idx"], arrays["lmk_bary_coords"] = _load_landmarks(args.landmarks)

    np.savez_compressed(args.out, **arrays)
    print("%s: %d vertices, %d triangles, %d joints, %d shape + %d expression components%s"
          % (args.out, num_vertices, faces.shape[0], num_joints, num_shape,
             num_components - num_shape, ", 68 landmarks" if args.landmarks else ""))


if __name__ == "__main__":
    main()
