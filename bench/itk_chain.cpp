#include "itk_chain.h"

#include <itkBinaryErodeImageFilter.h>
#include <itkBinaryThresholdImageFilter.h>
#include <itkCastImageFilter.h>
#include <itkDerivativeImageFilter.h>
#include <itkFlatStructuringElement.h>
#include <itkImportImageFilter.h>
#include <itkSubtractImageFilter.h>

namespace fabrica::bench {

std::size_t itk_chain(const std::vector<std::int32_t>& labels, const Grid& grid,
                      std::int32_t label) {
  using LabelImage = itk::Image<std::int32_t, 3>;
  using Mask = itk::Image<unsigned char, 3>;
  using Real = itk::Image<float, 3>;
  auto import = itk::ImportImageFilter<std::int32_t, 3>::New();
  itk::ImportImageFilter<std::int32_t, 3>::SizeType size;
  for (int a = 0; a < 3; ++a) size[a] = static_cast<itk::SizeValueType>(grid.size[a]);
  import->SetRegion(itk::ImportImageFilter<std::int32_t, 3>::RegionType(size));
  double spacing[3] = {grid.spacing.x, grid.spacing.y, grid.spacing.z};
  import->SetSpacing(spacing);
  import->SetImportPointer(const_cast<std::int32_t*>(labels.data()), labels.size(), false);

  auto mask = itk::BinaryThresholdImageFilter<LabelImage, Mask>::New();
  mask->SetInput(import->GetOutput());
  mask->SetLowerThreshold(label);
  mask->SetUpperThreshold(label);
  mask->SetInsideValue(1);
  mask->SetOutsideValue(0);

  using SE = itk::FlatStructuringElement<3>;
  SE::RadiusType radius;
  radius.Fill(1);
  auto erode = itk::BinaryErodeImageFilter<Mask, Mask, SE>::New();
  erode->SetInput(mask->GetOutput());
  erode->SetKernel(SE::Box(radius));
  erode->SetForegroundValue(1);
  erode->SetBoundaryToForeground(false);
  auto shell = itk::SubtractImageFilter<Mask, Mask, Mask>::New();
  shell->SetInput1(mask->GetOutput());
  shell->SetInput2(erode->GetOutput());

  auto real = itk::CastImageFilter<Mask, Real>::New();
  real->SetInput(mask->GetOutput());
  itk::DerivativeImageFilter<Real, Real>::Pointer d[3];
  for (unsigned a = 0; a < 3; ++a) {
    d[a] = itk::DerivativeImageFilter<Real, Real>::New();
    d[a]->SetInput(real->GetOutput());
    d[a]->SetDirection(a);
    d[a]->SetOrder(1);
    d[a]->Update();
  }
  shell->Update();
  const unsigned char* c = shell->GetOutput()->GetBufferPointer();
  const float* gx = d[0]->GetOutput()->GetBufferPointer();
  const float* gy = d[1]->GetOutput()->GetBufferPointer();
  const float* gz = d[2]->GetOutput()->GetBufferPointer();
  std::size_t points = 0;
  double check = 0;
  for (std::size_t n = 0; n < labels.size(); ++n)
    if (c[n]) {
      ++points;
      check += gx[n] + gy[n] + gz[n];
    }
  return points + (check > 1e300 ? 1 : 0);
}

}  // namespace fabrica::bench
