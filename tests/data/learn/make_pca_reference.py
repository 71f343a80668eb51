#!/usr/bin/python3
"""Reference standardisation and PCA for tests/engine/test_learn.cpp, computed by an
independent implementation (numpy + scikit-learn, Debian's python3-sklearn).

Run with /usr/bin/python3 (not a pyenv python):
    /usr/bin/python3 tests/data/learn/make_pca_reference.py > tests/data/learn/pca_reference.json

The matrix: 60 samples of 12 correlated features, one of them constant (no variance), so
the zero-variance rule is exercised too. Sign convention, as in persona::Pca: the entry of
largest magnitude of each principal axis is positive.
"""
import json
import sys

import numpy as np
import sklearn
from sklearn.decomposition import PCA
from sklearn.preprocessing import StandardScaler

rng = np.random.default_rng(20140)
latent = rng.normal(size=(60, 4)) * np.array([5.0, 2.0, 1.0, 0.3])
mixing = rng.normal(size=(4, 12))
x = latent @ mixing + 0.05 * rng.normal(size=(60, 12)) + rng.normal(size=12) * 3
x[:, 7] = 2.5  # constant column

scaler = StandardScaler().fit(x)
z = scaler.transform(x)
pca = PCA(svd_solver="full").fit(z)
components = pca.components_.copy()
for i in range(components.shape[0]):
    if components[i, np.argmax(np.abs(components[i]))] < 0:
        components[i] = -components[i]
projection = (z - pca.mean_) @ components.T

json.dump({
    "generator": "numpy %s, scikit-learn %s" % (np.__version__, sklearn.__version__),
    "x": x.tolist(),
    "mean": scaler.mean_.tolist(),
    "scale": scaler.scale_.tolist(),
    "z": z.tolist(),
    "pca_mean": pca.mean_.tolist(),
    "components": components.tolist(),
    "explained_variance": pca.explained_variance_.tolist(),
    "explained_variance_ratio": pca.explained_variance_ratio_.tolist(),
    "projection": projection.tolist(),
}, sys.stdout, indent=1)
sys.stdout.write("\n")
