import numpy as np
import omnisynth

traj = omnisynth.solve((3.0, 1.0, 0.5))  # goal (x, y, theta) from the origin
print(f"T = {traj.time:.6f} ({traj.family}, {traj.structure})")
try:
    import matplotlib.pyplot as plt
    xy = traj.sample_many(0.05)
    plt.plot(xy[:, 0], xy[:, 1]); plt.axis("equal"); plt.savefig("quickstart.png")
except ImportError:
    pass
table = omnisynth.Table.embedded()
print("costs", table.cost(np.array([[3.0, 1.0, 0.5], [-2.0, 4.0, 3.1]])))
