"""cf_deploy: from an exported mjswarm policy to a Crazyflie 2.1 out-of-tree controller.

- ``runtime/``: the fixed, hand-written C runtime (network layers, observation builder);
- ``policy_io``: read + validate an export (JSON + safetensors, no pickle);
- ``cwriter`` / ``golden`` / ``app``: the generated headers and the app folder;
- ``onnx_export``: the same actor as ONNX, checked with onnxruntime;
- ``cli``: ``mjswarm-deploy`` / ``python -m cf_deploy``.
"""
