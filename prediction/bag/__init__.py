"""Deformable bag prediction (thesis §4.2, Appendix B): tasks, data, keypoint graphs, models."""
