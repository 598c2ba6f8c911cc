use thinfilm_bake::{accuracy, bake, lut::*, Spectrum, Illuminant};
fn main() {
    let sp = Spectrum::reference(Illuminant::D65);
    let args: Vec<String> = std::env::args().collect();
    let ta: Axis = args[1].parse().unwrap(); let ca: Axis = args[2].parse().unwrap();
    for s in &args[3..] {
        let (w, h) = s.split_once('x').unwrap();
        let mut spec = LutSpec::soap_default();
        spec.width = w.parse().unwrap(); spec.height = h.parse().unwrap(); spec.thickness_axis = ta; spec.cos_axis = ca;
        let t = std::time::Instant::now();
        let lut = bake::bake(&spec, &|_| {});
        let tb = t.elapsed();
        let pts = accuracy::test_points(&spec, 100_000, 1);
        let a = accuracy::measure(&lut, &sp, &pts);
        println!("{s} {tb:?} d:{:?} c:{:?}: main {} worst {:?} | grazing {} worst {:?}", ta, ca, a.main, a.main.worst, a.grazing, a.grazing.worst);
    }
}
