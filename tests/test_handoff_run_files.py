from wrivinder.handoff.run_files import run_files


def test_a_run_s_files_and_its_models_are_named_once():
    run = run_files("{scene}")
    assert run.zenith_json == "results/{scene}/zenith.json" and run.ortho_png == "results/{scene}/zenith_ortho.png"
    assert run.model(2).dtm_json == "results/{scene}/models/2/dtm.json"
    assert run.log("sfm") == "results/{scene}/logs/sfm.log"
    assert run_files("V2").renders() == {"splat": "results/V2/zenith.png", "ortho": "results/V2/zenith_ortho.png"}
