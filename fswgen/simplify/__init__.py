"""The thesis' interval simplification (chapter 3, Fig. 3.3-3.4): intervals, box, steps 1-3, kw."""
