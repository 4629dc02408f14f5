"""Flight-software export of a trained recurrent policy (``hgg export``).

The export is three files in one folder: ``policy.onnx`` (the whole actor as one ONNX graph,
normaliser and action scaling included, the LSTM state as explicit inputs and outputs),
``policy.npz`` (the same numbers, for :mod:`~hgg.learn.export.numpy_forward`) and
``manifest.json`` (what the inputs and outputs mean, the state-reset rule, sha256 digests).
The network is float32 as trained, or float64 (``hgg export --dtype float64``: the same
parameters cast exactly, the reference being torch flown in float64).

Modules:

* :mod:`~hgg.learn.export.weights`: the actor of a loaded policy as plain arrays (torch);
* :mod:`~hgg.learn.export.numpy_forward`: the reference forward pass and its controller
  (NumPy only: no torch import);
* :mod:`~hgg.learn.export.onnx_graph`: the ONNX graph built from those arrays (onnx);
* :mod:`~hgg.learn.export.onnx_controller`: flying ``policy.onnx`` with ONNX Runtime;
* :mod:`~hgg.learn.export.manifest`: ``manifest.json``, digests and their checks;
* :mod:`~hgg.learn.export.write`: the ``hgg export`` work.

This file imports nothing, so that loading the NumPy forward pass does not load torch.
"""
