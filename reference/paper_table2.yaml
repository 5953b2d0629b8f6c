# The paper's Table 2 (wrivinder-paper.tex): its figures for the MC-Sat scenes, shown beside ours in the
# results table. Run time in minutes, errors in metres; .nan: World2Model not reported (under 67 % registered).
APL_Front_Door: {run_time_min: 228, world2model_m: 0.96, p67_m: 1.86, mean_m: 1.96, centroid_m: 0.86}
APL_Back_Door: {run_time_min: 296, world2model_m: 1.13, p67_m: 2.56, mean_m: 2.82, centroid_m: 0.76}
MUTC_A09: {run_time_min: 484, world2model_m: 3.36, p67_m: 18.33, mean_m: 18.86, centroid_m: 17.34}
MUTC_A10: {run_time_min: 522, world2model_m: 15.76, p67_m: 17.59, mean_m: 17.82, centroid_m: 16.96}
siteSTR0001: {run_time_min: 1560, world2model_m: .nan, p67_m: 56.88, mean_m: 57.22, centroid_m: 43.82}
siteSTR0003: {run_time_min: 2170, world2model_m: .nan, p67_m: 15.22, mean_m: 17.67, centroid_m: 11.56}
siteSTR0007: {run_time_min: 1485, world2model_m: 16.59, p67_m: 32.96, mean_m: 33.12, centroid_m: 24.18}
siteSTR0008: {run_time_min: 1805, world2model_m: .nan, p67_m: 73.58, mean_m: 86.44, centroid_m: 72.39}
siteSTR0098: {run_time_min: 1950, world2model_m: .nan, p67_m: 16.55, mean_m: 18.32, centroid_m: 6.24}
AMES_Hall: {run_time_min: 1055, world2model_m: 3.52, p67_m: 56.84, mean_m: 59.17, centroid_m: 55.42}
siteSTR0058: {run_time_min: 885, world2model_m: 3.22, p67_m: 11.23, mean_m: 11.88, centroid_m: 10.55}
siteSTR0059: {run_time_min: 272, world2model_m: 0.86, p67_m: 32.55, mean_m: 32.13, centroid_m: 31.86}
siteACC0003-finearts_Top_Right: {run_time_min: 425, world2model_m: 4.66, p67_m: 2.86, mean_m: 3.02, centroid_m: 2.16}
siteACC0004-mill19_Right_Side: {run_time_min: 650, world2model_m: 1.16, p67_m: 62.53, mean_m: 64.86, centroid_m: 44.9}
siteACC0153-rec-center_Front_Door: {run_time_min: 745, world2model_m: 1.24, p67_m: 56.22, mean_m: 59.15, centroid_m: 51.33}
