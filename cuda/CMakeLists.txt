# CUDA backend (optional).
