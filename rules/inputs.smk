# Input functions of the stage rules: what each stage reads depends on the scene (a tile or
# none, ground truth or none) and on config (the learned backends' extra inputs).


def geolocated_runs(wildcards):
    """The run folders of every geolocated model of the scene: the largest's, then models/<k>."""
    submodels = Path(checkpoints.sfm.get(scene=wildcards.scene).output.submodels)
    indices = sorted(int(p.name) for p in submodels.iterdir() if p.is_dir() and p.name.isdigit())
    run = run_files(wildcards.scene)
    return [run.root] + [run.model(k).root for k in indices]


def optional_satellite(wildcards):
    return scene_files(wildcards).get("satellite", [])


# The learned backends' extra inputs exist only when config selects them (with local
# weights): otherwise these are empty and the default rules' inputs are as they always were.
def segmentation_photos(wildcards):
    return scene_photos(wildcards) if wcfg.segmentation_needs_photos(SETTINGS) else []


def mono_depth_sparse(wildcards):
    return run_files(wildcards.scene).sparse if wcfg.mono_depth_enabled(SETTINGS) else []


def mono_depth_photos(wildcards):
    return scene_photos(wildcards) if wcfg.mono_depth_enabled(SETTINGS) else []


def metrics_inputs(wildcards):
    """What the scene has decides what is scored: a scene without a satellite tile (lund) has
    no geolocation, only World2Model."""
    files = scene_files(wildcards)
    inputs = {"sfm": run_files(wildcards.scene).sfm_json, "sparse": run_files(wildcards.scene).sparse}
    if "satellite" in files:
        inputs["cameras_gps"] = run_files(wildcards.scene).cameras_gps_csv
        inputs["models"] = run_files(wildcards.scene).models_json
    if "ground_truth" in files:
        inputs["ground_truth"] = files["ground_truth"]
    return inputs


def overlay_inputs(wildcards):
    files = scene_files(wildcards)
    if "satellite" not in files:
        raise WorkflowError(f"scene '{wildcards.scene}' has no satellite.tif, so it has no geolocation and no "
                            f"overlay (its metrics.json carries World2Model only)")
    inputs = {"satellite": files["satellite"],
              "cameras_gps": run_files(wildcards.scene).cameras_gps_csv,
              "placement": run_files(wildcards.scene).models_json}
    if "ground_truth" in files:
        inputs["ground_truth"] = files["ground_truth"]
    return inputs
