# The paper's depth reward (Eqs. 9-13).
thresh_m: 20.0          # depth clip, metres; NaN (nothing hit) counts as thresh
trim_fraction: 0.1      # lambda: fraction dropped at each end of the sorted window
crash_threshold: 0.07   # normalised D_new below which the drone has crashed (reward -1)
window_width_fraction: 0.5    # central window: PEDRA's 160 x 90 of 320 x 180, the same part of any camera
window_height_fraction: 0.5
