import matplotlib.pyplot as plt
import xarray as xr

ans = xr.open_dataset("results/answer.nc")      # the answer along the wall distance (finest dx)
fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
ax.fill_between(ans.L_over_H, ans.Phi_fallback_max_lower, ans.Phi_fallback_max_upper, alpha=0.3,
                label="uncertainty band")
ax.plot(ans.L_over_H, ans.Phi_fallback_max, marker="o", label="ensemble median")
ax.set(xlabel="wall distance L/H", ylabel="peak force Φ = 2F/(ρ₀gH²)",
       title=f"Fall-back peak force (dx = {1000 * float(ans.dx):g} mm, τ = {1000 * float(ans.tau):g} ms)")
ax.legend()
fig.savefig("Phi_fallback_max.png")
study = xr.open_dataset("results/study.nc")     # dims dx, wall_distance, member, tau (+ sensor, T)
print(study.Phi_max.sel(tau=0.004).median("member").to_pandas())
