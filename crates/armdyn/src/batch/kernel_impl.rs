//! The `impl Kernel` block that every batch kernel's macro writes ([`super::kernel`]'s table,
//! [`super::task_kernel`]'s frame kernels).

/// `impl Kernel for $name`: its input names, `WIDE` where asked, its width of one state's
/// result, its quantity, its `check` where it has its own, and its call, with the kernel itself
/// bound to `$k`. The names it uses (`Kernel`, `Model`, `Data`, `Real`, `Result`) are the
/// calling module's.
macro_rules! impl_kernel {
    (
        $name:ident, inputs $inputs:expr, width |$wm:ident| $width:expr, quantity $quantity:literal,
        $(wide $wide:ident,)? $(check |$cm:ident, $crow:ident| $check:expr,)?
        |$k:pat_param, $model:ident, $data:ident, $x:ident, $out:ident| $eval:expr
    ) => {
        impl Kernel for $name {
            const INPUTS: usize = $inputs.len();
            $(const $wide: bool = true;)?
            fn input_names(&self) -> &'static [&'static str] {
                &$inputs
            }
            #[allow(unused_variables)]
            fn width(&self, $wm: &Model) -> usize {
                $width
            }
            fn quantity(&self) -> &'static str {
                $quantity
            }
            $(
                fn check(&self, $cm: &Model, $crow: &[f64]) -> Result<()> {
                    $check
                }
            )?
            #[inline]
            #[allow(unused_variables)]
            fn eval<'d, S: Real>(
                &self,
                $model: &Model,
                $data: &'d mut Data<S>,
                $x: &[&[S]],
                $out: &mut [S],
            ) -> Result<Option<&'d [S]>> {
                let $k = self;
                $eval
            }
        }
    };
}
pub(super) use impl_kernel;
