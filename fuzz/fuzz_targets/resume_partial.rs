//! `--resume` of a partial of arbitrary bytes (CSV, JSON lines or `.npy`, the first
//! byte picks the format and whether a pose has several rows), beside a matching
//! fingerprint: the partial is refused or kept in part, never a panic; what is kept
//! then parses again.
#![no_main]

use antik::io::solutions::{Layout, SolutionFormat, SolutionWriter};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let (format, ext) = match which % 3 {
        0 => (SolutionFormat::Csv, "csv"),
        1 => (SolutionFormat::Jsonl, "jsonl"),
        _ => (SolutionFormat::Npy, "npy"),
    };
    let multi = which & 0x10 != 0;
    let Ok(layout) = Layout::new(format, 6, multi, false) else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("antik-fuzz-resume-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let out = dir.join(format!("o.{ext}"));
    let print = "{\"fuzz\":1}";
    let _ = std::fs::write(dir.join(format!("o.{ext}.partial")), rest);
    let _ = std::fs::write(dir.join(format!("o.{ext}.partial.meta")), print);
    let limits = [[-3.2, 3.2]; 6];
    if let Ok((w, kept)) = SolutionWriter::resume(&out, layout, print, &limits) {
        if format != SolutionFormat::Npy {
            assert_eq!(kept.ids.len() as u64, kept.poses, "one id a pose kept");
        }
        drop(w);
        // What was kept is a partial this layout accepts again.
        let again = SolutionWriter::resume(&out, layout, print, &limits);
        assert!(again.is_ok(), "{:?}", again.err());
    }
    let _ = std::fs::remove_dir_all(&dir);
});
