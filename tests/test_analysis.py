import json

from ssrs_torchrl.analysis.aggregate import describe, load_summaries, main, table


def _write(tmp_path, name, shaping, seed, rates):
    d = tmp_path / name
    d.mkdir()
    hist = [{"env_steps": 100 * (i + 1), "eval/return": -10.0 + r, "eval/success_rate": r} for i, r in enumerate(rates)]
    hit = [h["env_steps"] for h in hist if h["eval/success_rate"] >= 0.9]
    (d / "summary.json").write_text(json.dumps({
        "env": "fetch_reach", "algo": "ddpg", "shaping": shaping, "seed": seed, "fps": 50.0,
        "best_eval_success_rate": max(rates), "final_eval_success_rate": rates[-1],
        "best_eval_return": max(rates) - 10, "final_eval_return": rates[-1] - 10,
        "env_steps_to_success_0.9": hit[0] if hit else None, "eval_history": hist}))


def test_table_reports_mean_and_std_over_seeds(tmp_path, capsys):
    _write(tmp_path, "a", "none", 0, [0.0, 0.5])
    _write(tmp_path, "b", "none", 1, [0.5, 1.0])
    _write(tmp_path, "c", "ssrs", 0, [1.0, 1.0])
    text = table(load_summaries(tmp_path), ["shaping"])
    none_row = next(line for line in text.splitlines() if line.startswith("none"))
    assert "0.75 ± 0.25" in none_row  # best success: mean(0.5, 1.0), std 0.25
    assert "200 ± 0 (1/2 reached)" in none_row
    main([str(tmp_path), "--by", "shaping", "--plot", str(tmp_path / "c.png")])
    assert (tmp_path / "c.png").stat().st_size > 0
    assert "ssrs" in capsys.readouterr().out


def test_describe_never():
    assert describe([None, None]) == "never"


def test_curves_plot_the_success_rate_only_where_every_run_reports_one(tmp_path):
    from ssrs_torchrl.analysis.aggregate import default_metric

    _write(tmp_path, "a", "none", 0, [0.0, 0.5])
    fetch = load_summaries(tmp_path)
    assert default_metric(fetch) == "eval/success_rate"
    atari = [{**s, "eval_history": [{"env_steps": h["env_steps"], "eval/return": h["eval/return"]}
                                    for h in s["eval_history"]]} for s in fetch]
    assert default_metric(atari) == "eval/return"
