// A pass that only colours films: one film evaluation per invocation over a list of (d, cos)
// pairs, so that the film methods' cost can be measured apart from the tracing around them. Run
// by `thinfilm_render::compute::ListPass` (bindings LIST_INPUTS_BINDING and LIST_OUTPUTS_BINDING,
// workgroup LIST_WORKGROUP_SIZE) from the benchmark's `film_pass`; the test
// `shader_twins::the_film_only_pass_evaluates_the_film_methods` holds it to the CPU films.

@group(0) @binding(20) var<storage, read> film_inputs: array<vec2<f32>>;
@group(0) @binding(21) var<storage, read_write> film_outputs: array<vec4<f32>>;

@compute @workgroup_size(64)
fn film_only(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&film_inputs) {
        return;
    }
    let input = film_inputs[id.x];
    let r = film_reflectance(bubbles[0], input.x, input.y);
    film_outputs[id.x] = vec4<f32>(0.5 * (r.s + r.p), 1.0);
}
