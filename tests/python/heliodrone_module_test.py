"""The Python module (src/python/heliodrone_module.cpp) as a notebook user calls it.

Run by CTest with the built module on PYTHONPATH: python3 heliodrone_module_test.py SOURCE_DIR
"""
import json
import os
import sys
import tempfile
import unittest

import heliodrone

SOURCE = sys.argv.pop(1) if len(sys.argv) > 1 else os.getcwd()
FORMULATION = os.path.join(SOURCE, "formulations", "thesis-40min.toml")
CORPUS = os.path.join(SOURCE, "tests", "batch", "corpus")


def without_seconds(records):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in records]


class Design(unittest.TestCase):
    def test_returns_the_design_commands_json_as_a_dict(self):
        r = heliodrone.design(FORMULATION, overrides={"design.payload.water_g": 800})
        self.assertIsInstance(r, dict)
        self.assertEqual(r["status"], "optimal")
        self.assertAlmostEqual(r["objective"]["value"], 12.1974, places=4)  # docs/guide.md: AUW 12 197 g
        self.assertEqual(r["design"]["motor"], "tmotor-mn701s-kv135")
        self.assertEqual(r["formulation"]["overrides"], {"design.payload.water_g": "800"})

    def test_overrides_take_lists_strings_and_booleans(self):
        r = heliodrone.design(FORMULATION, overrides={"design.rotors": [4, 6], "design.pairing.mode": "combinations",
                                                      "design.constraints.thrust_to_weight": False}, nlp="none")
        self.assertIn(r["design"]["rotors"], (4, 6))
        names = [c["name"] for c in r["design"]["constraints"]]
        self.assertNotIn("thrust_to_weight", names)

    def test_bad_input_raises_an_error_with_file_line_and_column(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "bad.toml")
            with open(FORMULATION) as f:
                text = f.read()
            with open(path, "w") as f:
                f.write(text.replace("water_g = 800", "water_g = -800"))
            with self.assertRaises(heliodrone.Error) as e:
                heliodrone.design(path)
            err = e.exception
            self.assertEqual(err.file, path)
            self.assertGreater(err.line, 0)
            self.assertGreater(err.column, 0)
            self.assertEqual(err.code, "invalid input")
            self.assertTrue(str(err).startswith(f"{path}:{err.line}:{err.column}:"), str(err))
        with self.assertRaises(heliodrone.Error) as e:
            heliodrone.design(FORMULATION, overrides={"design.payload.water_g": float("nan")})
        with self.assertRaises(heliodrone.Error) as e:
            heliodrone.design(FORMULATION, overrides={"design.payload.nothing": 1})
        self.assertIn("(override)", str(e.exception))


class Batch(unittest.TestCase):
    def test_returns_one_dict_per_case_and_two_workers_give_the_same(self):
        study = os.path.join(CORPUS, "one-by-one.toml")
        one = heliodrone.batch(study)
        two = heliodrone.batch(study, jobs=2)
        self.assertEqual(len(one), 8)
        self.assertEqual([r["case"] for r in one], list(range(8)))
        self.assertEqual(without_seconds(one), without_seconds(two))
        first = one[0]
        for key in ("case", "inputs", "status", "message", "objective", "design", "performance", "constraints",
                    "seconds", "provenance"):
            self.assertIn(key, first)
        # A record is the design call of the same case.
        d = heliodrone.design(FORMULATION, overrides=first["inputs"], explain=False)
        self.assertEqual(first["objective"]["value"], d["objective"]["value"])
        self.assertEqual(first["design"]["combination"], d["design"]["combination"])

    def test_writes_the_output_folder_when_asked(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "out")
            recs = heliodrone.batch(os.path.join(CORPUS, "case-list.toml"), out=out)
            with open(os.path.join(out, "cases.jsonl")) as f:
                lines = [json.loads(l) for l in f]
            self.assertEqual(without_seconds(lines), without_seconds(recs))
            self.assertTrue(os.path.exists(os.path.join(out, "cases.csv")))
            again = heliodrone.batch(os.path.join(CORPUS, "case-list.toml"), out=out, resume=True)
            self.assertEqual(without_seconds(again), without_seconds(recs))
            # Without resume the folder is refused, in Python's words, not the command line's.
            with self.assertRaises(heliodrone.Error) as e:
                heliodrone.batch(os.path.join(CORPUS, "case-list.toml"), out=out)
            self.assertIn("resume=True", str(e.exception))
            self.assertNotIn("--resume", str(e.exception))

    def test_a_bad_study_raises_with_its_position(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "s.toml")
            with open(path, "w") as f:
                f.write(f'[study]\nformulation = "{FORMULATION}"\n[[study.parameters]]\n'
                        'key = "design.payload.waterg"\nvalues = [1]\n')
            with self.assertRaises(heliodrone.Error) as e:
                heliodrone.batch(path)
            self.assertEqual((e.exception.line, e.exception.column), (4, 7))
            self.assertIn("is not a formulation key", str(e.exception))


if __name__ == "__main__":
    unittest.main(verbosity=2)
